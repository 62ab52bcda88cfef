// The DICOMweb client's parts that need no server (the real PACS: tests/pacs_test.sh).
#include "pacs/dicomweb.h"

#include <gtest/gtest.h>

namespace {

TEST(Multipart, PartsComeBackWhole) {
  const std::string type = "multipart/related; type=\"application/dicom\"; boundary=abc-123";
  const std::string body =
      "--abc-123\r\nContent-Type: application/dicom\r\n\r\nfirst\r\n--abc-123\r\n"
      "Content-Type: application/dicom\r\nContent-Length: 13\r\n\r\nsecond\r\n\r\nbytes\r\n"
      "--abc-123--\r\n";
  auto parts = pacs::SplitMultipart(body, type);
  ASSERT_TRUE(parts.ok()) << parts.status().ToString();
  ASSERT_EQ(parts->size(), 2u);
  EXPECT_EQ((*parts)[0], "first");
  EXPECT_EQ((*parts)[1], "second\r\n\r\nbytes");
  // A quoted boundary, and no parts at all.
  auto none = pacs::SplitMultipart("--q--\r\n", "multipart/related; boundary=\"q\"");
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
}

TEST(Multipart, TruncatedOrForeignBodiesAreRefused) {
  const std::string type = "multipart/related; boundary=b";
  EXPECT_FALSE(pacs::SplitMultipart("--b\r\nX: y\r\n\r\nhalf a part", type).ok());
  EXPECT_FALSE(pacs::SplitMultipart("--b\r\nno end of headers", type).ok());
  EXPECT_FALSE(pacs::SplitMultipart("anything", "application/dicom+json").ok());
  EXPECT_FALSE(pacs::SplitMultipart("--b--", "multipart/related").ok());  // no boundary
}

TEST(DicomWebClient, OnlyHttpUrlsAndReadablePasswords) {
  pacs::PacsOptions ftp;
  ftp.url = "ftp://pacs/dicom-web";
  EXPECT_FALSE(pacs::DicomWebClient::Create(ftp).ok());
  pacs::PacsOptions o;
  o.url = "http://127.0.0.1:9/dicom-web", o.user = "user", o.passwordFile = "/nonexistent/password";
  EXPECT_FALSE(pacs::DicomWebClient::Create(o).ok());
  // Nothing listens on port 9: one line naming the server, no hang.
  o.passwordFile.clear();
  o.timeoutSeconds = 5;
  auto client = pacs::DicomWebClient::Create(o);
  ASSERT_TRUE(client.ok());
  auto studies = (*client)->ListStudies();
  ASSERT_FALSE(studies.ok());
  EXPECT_NE(studies.status().message().find("127.0.0.1:9"), std::string::npos);
  EXPECT_FALSE((*client)->RetrieveSeries("1.2", "../x", "/tmp").ok());
}

}  // namespace
